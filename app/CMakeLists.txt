# The front ends, each a thin layer over the workflows: the CLI (cli/, the `impactwall` tool)
# and the Qt wizard (gui/, `impactwall-gui`, built only where Qt 6 Widgets is found).
add_subdirectory(cli)
add_subdirectory(gui)
