"""Figures and reports; the only package that imports matplotlib.

Modules are imported on demand (``from geardyn.report.plot_stiffness import figure_tvms``), so
importing geardyn never loads matplotlib.
"""
