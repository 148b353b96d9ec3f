# Embree reference backend: issue 5. Nothing is built here yet.
