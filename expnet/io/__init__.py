"""Files: networks as JSON, atomic writes, strict reads, export to graph tools."""
