"""ERM tactor physics and speed control (paper section 3, eqs 3-10; erm-tactor-physics.md).

``params`` (eq 3 constants), ``plant`` (eq 3 for N motors), ``encoder`` (QRE1113 marks),
``control`` (the PARAMS controllers 0-3), ``bank`` (the fake TCU's motors), and the tools
behind ``tactile-hil tactor identify|design|step``.
"""
