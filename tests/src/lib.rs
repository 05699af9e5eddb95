//! Integration tests of the x4-formation workspace; the test files live in `tests/tests/`.
