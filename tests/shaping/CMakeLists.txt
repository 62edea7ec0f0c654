# tests for shaping
