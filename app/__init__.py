"""The web app: lays out and calls what ``model`` does."""
