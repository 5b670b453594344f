"""Research scripts: each measures one question about the studies (analyses/README.md lists them)."""
