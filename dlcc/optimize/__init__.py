"""The optimizer: transcription of the dynamics, the LP or QP of one step, and the methods."""
