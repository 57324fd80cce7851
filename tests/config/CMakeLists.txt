# tests for config/
