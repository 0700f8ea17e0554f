# The bare table: nothing on it.
objects: []
