# One folder per module; each examples/<module>/CMakeLists.txt calls ctrlkit_add_example.
ctrlkit_add_module_folders()
