"""Report helpers: atomic output writing, figure saving and the HTML index of thesis figures."""

from analysis.report.io import atomic_path, save_figure, write_table

__all__ = ["atomic_path", "save_figure", "write_table"]
