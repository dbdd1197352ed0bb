"""`cdpr bench`: every solver timed side by side with what a user would use instead (docs/benchmarks.md)."""

from cdpr.bench.run import markdown_table, run

__all__ = ["markdown_table", "run"]
