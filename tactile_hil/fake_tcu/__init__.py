"""The fake TCU: the device of docs/protocol.md in Python, in-process or as its own process."""
