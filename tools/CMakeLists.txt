# Thin command-line shells over the libraries (binaries autopose_*).
autopose_add_tool(template SOURCES autopose_template.cpp DEPS autopose_common pcl_common)
