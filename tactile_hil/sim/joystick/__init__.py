"""``--pilot joystick``: a game controller flies the JSBSim model (SDL2 through pysdl2)."""
