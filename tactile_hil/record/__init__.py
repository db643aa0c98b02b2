"""Recording every tick to one SQLite file per run, and the plots and exports read from it."""
