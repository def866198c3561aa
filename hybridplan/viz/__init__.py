"""Figures: maps, scenes, paths, searched cells and force fields (matplotlib)."""

from .plotting import plot_cells, plot_force_field, plot_grid, plot_path, plot_scene, save_figure

__all__ = ["plot_grid", "plot_scene", "plot_path", "plot_cells", "plot_force_field", "save_figure"]
