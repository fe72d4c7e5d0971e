"""RBF-FD on fixed nodes (docs/rbffd.md)."""
