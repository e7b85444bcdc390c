"""The application: the ``hmobbpso`` command line and the planner window.

Nothing in the library imports from here.
"""
