import sys

from tactile_hil.fake_tcu.cli import main

sys.exit(main())
