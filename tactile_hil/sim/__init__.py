"""Where the aircraft state comes from: JSBSim, X-Plane, or JSBSim shown in X-Plane."""
