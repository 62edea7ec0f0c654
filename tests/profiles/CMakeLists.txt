# tests for profiles
