# tests for evaluation
