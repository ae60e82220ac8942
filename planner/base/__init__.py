"""What every other part of climb stands on, importing nothing of climb but this package.

Owns the exception hierarchy and exit codes (`errors`), interrupts (`interrupts`: Ctrl-C and SIGTERM end every
phase with exit 130), all-or-none file writes (`atomic`), and the text readers every file format shares
(`textfile`: one-line messages naming a file and line; `tomlio`: TOML with the line of every key).
`models` may not import it (it has its own `models.errors`); everything in `planner` and `viz` may.
"""
