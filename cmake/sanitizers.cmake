# Sanitizer builds: filled in by the sanitizer work (docs/testing.md).
