"""Figures of a sweep (placeholder until the figures land)."""


def write_sweep_plots(out):
    return []
