"""Studies that justify the project's choices (each runnable with ``python -m``)."""
