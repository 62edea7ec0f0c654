# tests for smoke
