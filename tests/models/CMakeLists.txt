# tests for models
