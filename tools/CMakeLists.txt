# Thin command-line shells over the libraries (binaries autopose_*).
