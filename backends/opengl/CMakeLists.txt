# OpenGL impostor backend: issue 6. Nothing is built here yet.
