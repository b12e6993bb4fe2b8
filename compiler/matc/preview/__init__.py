"""The headless preview renderer: meshes, textures, rendering."""
