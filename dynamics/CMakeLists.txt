# module dynamics: filled in by its owner
