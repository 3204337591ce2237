"""`reflexwalk reproduce`: every result of the seed paper beside this project's (docs/reproduction.md)."""
