# The python/pytest test when the module could not be built: fails with what to install.
message(FATAL_ERROR "the Python module was not built: install pybind11-dev python3-dev python3-numpy "
                    "python3-pytest python3-matplotlib (scripts/packages-test.txt) and configure again")
