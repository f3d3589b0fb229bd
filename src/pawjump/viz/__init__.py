"""Figures and views: plots and their captions, the animation, the interactive viewer and MJCF export.

Imports ``runs`` and what is below it.
"""
