# module shaping: filled in by its owner
