"""One-off experiments behind claims of the docs that no study covers; each writes a small
committed result folder under ``results/`` (see ``results/README.md``)."""
