# tests for daemon/
