# tests for planner
