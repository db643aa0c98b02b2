"""The logic side: pure functions from aircraft state to tactile frame (DESIGN.md section 3)."""
