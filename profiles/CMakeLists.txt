# module profiles: filled in by its owner
