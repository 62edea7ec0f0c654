# module planner: filled in by its owner
