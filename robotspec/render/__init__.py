"""Text (rich), LaTeX, Markdown and JSON views of every result."""
