# module io: filled in by its owner
