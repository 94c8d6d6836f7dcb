"""The view layer: figures of results (matplotlib) and the browser view (meshcat).

Neither is imported by ``import afbdsc_nlink``: ``views.plots`` needs matplotlib (it never
selects a backend, so a notebook keeps its own), ``views.meshcat`` the ``viz`` extra.
"""
