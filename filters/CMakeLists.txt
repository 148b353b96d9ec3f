# Pathlines, cut planes, continuum filters arrive with later issues; nothing is built here yet.
