# tests of this stage
