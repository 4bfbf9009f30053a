"""Many solves of one task: sweeps of its fields (capacity curves, load maps) and the minimum time.

- :mod:`.spec`: what varies (``--vary NAME=START:STOP:COUNT``, a sweep YAML) and the grid of points;
- :mod:`.table`: the table of finished points on disk, appended as they finish, read to resume;
- :mod:`.runner`: the points solved on local processes or a Dask cluster, warm-started from their
  neighbours;
- :mod:`.mintime`: the shortest motion time that carries a given payload.
"""
