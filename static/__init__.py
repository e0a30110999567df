"""Browser panels served by the server (package data)."""
