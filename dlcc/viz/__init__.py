"""Viewers of a result: Meshcat playback and static HTML (meshcat_view), PNG figures (plots)."""
