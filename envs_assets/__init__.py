"""Package data: object sets, meshes."""
