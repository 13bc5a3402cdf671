"""The application layer: command line, scenario files, the reproduction, workflows,
plots and atomic output files.  Nothing in the library imports from here.
"""
