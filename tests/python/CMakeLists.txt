# pytest (Debian's python3-pytest) over the binfuse Python module, run by ctest with PYTHONPATH at
# the build's python folder. PythonBindings: bad inputs, analytic truth, and simulate / detect /
# evaluate_mesh against the CLI on a small simulated scene (unit); PythonRealdata:
# the module against the CLI on the shared 7-Scenes frames and ROBI sample, and the example script
# (realdata: skipped with the reason when ../shared/data is absent).
set(binfuse_pytest ${BINFUSE_PYTHON_EXECUTABLE} -m pytest -q -p no:cacheprovider)
set(binfuse_pytest_env
    "PYTHONPATH=$<TARGET_FILE_DIR:binfuse_python>"
    "PYTHONDONTWRITEBYTECODE=1"
    "BINFUSE_BINARY=$<TARGET_FILE:binfuse>"
    "BINFUSE_SOURCE_DIR=${PROJECT_SOURCE_DIR}"
    "BINFUSE_SHARED_DATA=${BINFUSE_SHARED_DIR}/data")
add_test(NAME PythonBindings
         COMMAND ${binfuse_pytest} test_bad_inputs.py test_fusion.py test_eval.py test_nbv.py
         WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR})
set_tests_properties(PythonBindings PROPERTIES LABELS unit ENVIRONMENT "${binfuse_pytest_env}")
add_test(NAME PythonRealdata
         COMMAND ${binfuse_pytest} test_realdata.py
         WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR})
set_tests_properties(PythonRealdata PROPERTIES LABELS realdata ENVIRONMENT "${binfuse_pytest_env}")
