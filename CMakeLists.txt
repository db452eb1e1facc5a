cmake_minimum_required(VERSION 3.25)
project(headstart VERSION 0.1.0 LANGUAGES CXX
        DESCRIPTION "Multi-robot task allocation and scheduling with warm-started MILP solvers")

option(HEADSTART_WERROR "Treat compiler warnings as errors" OFF)
option(HEADSTART_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(HEADSTART_BUILD_TESTS "Build the test suite" ON)
option(HEADSTART_BUILD_BENCH "Build the benchmarks" ON)
option(HEADSTART_FUZZ "Build the libFuzzer targets (clang)" OFF)
option(HEADSTART_MPI "Distribute bench runs over MPI ranks (OpenMPI)" ON)
option(HEADSTART_WITH_TORCH "Build the learned policies and their training (libtorch)" ON)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(HeadstartOptions)
include(GNUInstallDirs)

find_package(PkgConfig REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(fmt REQUIRED)
find_package(spdlog REQUIRED)
find_package(CLI11 REQUIRED)
find_package(Boost 1.74 REQUIRED COMPONENTS graph)
find_package(ompl REQUIRED)
find_package(TBB REQUIRED)
pkg_check_modules(CAIRO REQUIRED IMPORTED_TARGET cairo)
pkg_check_modules(CBC REQUIRED IMPORTED_TARGET cbc osi-clp)
find_path(GLPK_INCLUDE_DIR glpk.h REQUIRED)
find_library(GLPK_LIBRARY glpk REQUIRED)
# libtorch (Debian's libtorch-dev, CPU): its config sets TORCH_LIBRARIES.
if(HEADSTART_WITH_TORCH)
  find_package(Torch REQUIRED)
endif()
find_package(Threads REQUIRED)
include(engines)

add_library(headstart
  src/core/bytes.cpp
  src/core/error.cpp
  src/core/files.cpp
  src/core/geometry.cpp
  src/core/random.cpp
  src/world/instance.cpp
  src/motion/free_space.cpp
  src/motion/graph_search.cpp
  src/motion/visibility_planner.cpp
  src/motion/roadmap_planner.cpp
  src/motion/planner.cpp
  src/schedule/itinerary.cpp
  src/world/schedule.cpp
  src/schedule/timing.cpp
  src/schedule/validator.cpp
  src/gen/generator.cpp
  src/io/json_reader.cpp
  src/io/import.cpp
  src/io/instance_json.cpp
  src/io/schedule_json.cpp
  src/io/option_json.cpp
  src/methods/report_json.cpp
  src/methods/outcome.cpp
  src/milp/conflict.cpp
  src/render/render.cpp
  src/render/time_scale.cpp
  src/render/viewer.cpp
  src/core/progress.cpp
  src/core/option_registry.cpp
  src/core/names.cpp
  src/core/stats.cpp
  src/core/provenance.cpp
  src/core/interrupt.cpp
  src/core/parallel.cpp
  src/core/workers.cpp
  src/milp/model.cpp
  src/milp/formulation.cpp
  src/milp/solver.cpp
  src/milp/cbc_solver.cpp
  src/milp/glpk_solver.cpp
  src/milp/highs_solver.cpp
  src/milp/cpsat_solver.cpp
  src/milp/worker_process.cpp
  src/milp/isolated_solver.cpp
  src/milp/scheduling_solver.cpp
  src/milp/solve_json.cpp
  src/heuristics/edf.cpp
  src/heuristics/registry.cpp
  src/heuristics/least_slack.cpp
  src/search/subproblem.cpp
  src/search/repair.cpp
  src/search/trust_region.cpp
  src/search/lns.cpp
  src/search/parallel_lns.cpp
  src/methods/method_run.cpp
  src/methods/registry.cpp
  src/methods/options.cpp
  src/methods/start.cpp
  src/methods/repair_stage.cpp
  src/methods/lns_stage.cpp
  src/methods/trust_region_stage.cpp
  src/methods/local_branching.cpp
  src/methods/proof.cpp
  src/methods/escalation_stage.cpp
  src/methods/recipes.cpp
  src/bench/bench.cpp
  src/bench/run_store.cpp
  src/bench/run_record.cpp
  src/bench/evaluate.cpp
  src/bench/report.cpp
  src/render/chart.cpp
  src/render/picture.cpp
  src/learn/features.cpp
  src/learn/hood_samples.cpp
  src/learn/expert.cpp
  src/learn/registry.cpp
)
if(HEADSTART_WITH_TORCH)
  target_sources(headstart PRIVATE src/learn/network.cpp src/learn/train.cpp src/learn/hood_selector.cpp)
else()
  target_sources(headstart PRIVATE src/learn/no_torch.cpp)
endif()
# A generated source naming the commit, refreshed at every build (cmake/build_commit.cmake)
# and rewritten only when the commit changes, so nothing else rebuilds.
set(HEADSTART_COMMIT_SOURCE ${CMAKE_CURRENT_BINARY_DIR}/generated/build_commit.cpp)
add_custom_target(headstart_commit
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR} -DOUT=${HEADSTART_COMMIT_SOURCE}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/cmake/build_commit.cmake
  BYPRODUCTS ${HEADSTART_COMMIT_SOURCE}
  COMMENT "headstart: commit of this build")
target_sources(headstart PRIVATE ${HEADSTART_COMMIT_SOURCE})
add_dependencies(headstart headstart_commit)
# The viewer's script and style, kept in files of their own and embedded at build time.
foreach(asset IN ITEMS viewer.js:kViewerScript viewer.css:kViewerStyle)
  string(REPLACE ":" ";" asset "${asset}")
  list(GET asset 0 asset_file)
  list(GET asset 1 asset_name)
  set(asset_out ${CMAKE_CURRENT_BINARY_DIR}/generated/embed_${asset_name}.cpp)
  add_custom_command(
    OUTPUT ${asset_out}
    COMMAND ${CMAKE_COMMAND} -DINPUT=${CMAKE_CURRENT_SOURCE_DIR}/src/render/${asset_file}
            -DOUT=${asset_out} -DNAME=${asset_name} -P ${CMAKE_CURRENT_SOURCE_DIR}/cmake/embed.cmake
    DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/render/${asset_file}
            ${CMAKE_CURRENT_SOURCE_DIR}/cmake/embed.cmake
    COMMENT "headstart: embedding src/render/${asset_file}")
  target_sources(headstart PRIVATE ${asset_out})
endforeach()
# Boost.Geometry's buffer trips a false -Wmaybe-uninitialized at -O2.
set_source_files_properties(src/core/geometry.cpp PROPERTIES COMPILE_OPTIONS -Wno-maybe-uninitialized)
add_library(headstart::headstart ALIAS headstart)
if(HEADSTART_MPI)
  find_package(MPI COMPONENTS CXX)
endif()
set(HEADSTART_MPI_LINKED OFF)
if(HEADSTART_MPI AND MPI_CXX_FOUND)
  set(HEADSTART_MPI_LINKED ON)
  target_link_libraries(headstart PRIVATE MPI::MPI_CXX)
  set_source_files_properties(src/core/parallel.cpp PROPERTIES COMPILE_DEFINITIONS HEADSTART_WITH_MPI)
  message(STATUS "headstart: MPI support on (${MPI_CXX_LIBRARIES})")
else()
  message(STATUS "headstart: MPI support off")
endif()
headstart_target_settings(headstart)
target_include_directories(headstart
  PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
         $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
# Third-party include folders are marked SYSTEM so that their warnings stay theirs.
target_include_directories(headstart SYSTEM PRIVATE ${OMPL_INCLUDE_DIRS} ${GLPK_INCLUDE_DIR})
target_link_libraries(headstart
  PUBLIC nlohmann_json::nlohmann_json
  PRIVATE fmt::fmt spdlog::spdlog Boost::graph ${OMPL_LIBRARIES} PkgConfig::CAIRO PkgConfig::CBC
          ${GLPK_LIBRARY} TBB::tbb ${TORCH_LIBRARIES})
# The engines' workers (cmake/engines.cmake): the build's own when run from the build, else
# where installed; "" where the engine is left out.
set_source_files_properties(src/milp/highs_solver.cpp src/milp/cpsat_solver.cpp PROPERTIES COMPILE_DEFINITIONS
  "HEADSTART_HIGHS_WORKER_BUILD=\"${HEADSTART_HIGHS_WORKER}\";HEADSTART_CPSAT_WORKER_BUILD=\"${HEADSTART_CPSAT_WORKER}\";HEADSTART_WORKER_INSTALL_DIR=\"${CMAKE_INSTALL_FULL_LIBEXECDIR}/headstart\"")
foreach(_hs_worker IN ITEMS headstart_highs_worker headstart_cpsat_worker)
  if(TARGET ${_hs_worker})
    add_dependencies(headstart ${_hs_worker})
  endif()
endforeach()
# Shipped models: found in the source tree when run from the build, else where installed.
set_source_files_properties(src/learn/registry.cpp PROPERTIES COMPILE_DEFINITIONS
  "HEADSTART_SOURCE_MODELS_DIR=\"${CMAKE_CURRENT_SOURCE_DIR}/models\";HEADSTART_INSTALL_MODELS_DIR=\"${CMAKE_INSTALL_FULL_DATADIR}/headstart/models\"")

add_executable(headstart_cli
  src/cli/main.cpp
  src/cli/options.cpp
  src/cli/info.cpp
  src/cli/site_commands.cpp
  src/cli/demo.cpp
  src/cli/solve_commands.cpp
  src/cli/bench_command.cpp
  src/cli/learn_commands.cpp
)
set_target_properties(headstart_cli PROPERTIES OUTPUT_NAME headstart)
headstart_target_settings(headstart_cli)
target_link_libraries(headstart_cli PRIVATE headstart CLI11::CLI11 fmt::fmt spdlog::spdlog)

if(HEADSTART_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()

# The Python module (pybind11), on where Debian's python3 and pybind11 are found: build/python
# holds an importable package (PYTHONPATH=build/python). Pinned to /usr/bin/python3 (the
# interpreter python3-dev and python3-torch belong to) unless Python3_EXECUTABLE is given.
option(HEADSTART_PYTHON "Build the Python module (pybind11)" ON)
set(HEADSTART_PYTHON_BUILT OFF)
if(HEADSTART_PYTHON)
  if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
    set(Python3_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "Python of the bindings and their tests")
  endif()
  find_package(Python3 COMPONENTS Interpreter Development.Module)
  if(Python3_FOUND)
    find_package(pybind11 2.10 CONFIG)
  endif()
  if(Python3_FOUND AND pybind11_FOUND)
    set(HEADSTART_PYTHON_BUILT ON)
    set_target_properties(headstart PROPERTIES POSITION_INDEPENDENT_CODE ON)
    pybind11_add_module(headstart_python MODULE NO_EXTRAS src/python/bindings.cpp)
    set_target_properties(headstart_python PROPERTIES OUTPUT_NAME _headstart
      LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/python/headstart)
    headstart_target_settings(headstart_python)
    target_link_libraries(headstart_python PRIVATE headstart)
    file(GLOB HEADSTART_PY_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/python/headstart/*.py
         ${CMAKE_CURRENT_SOURCE_DIR}/python/headstart/*.pyi ${CMAKE_CURRENT_SOURCE_DIR}/python/headstart/py.typed)
    # The pure-Python files beside the module, copied again whenever one of them changes.
    add_custom_command(OUTPUT ${CMAKE_BINARY_DIR}/python/headstart.stamp
      COMMAND ${CMAKE_COMMAND} -E make_directory ${CMAKE_BINARY_DIR}/python/headstart
      COMMAND ${CMAKE_COMMAND} -E copy_if_different ${HEADSTART_PY_SOURCES} ${CMAKE_BINARY_DIR}/python/headstart/
      COMMAND ${CMAKE_COMMAND} -E touch ${CMAKE_BINARY_DIR}/python/headstart.stamp
      DEPENDS ${HEADSTART_PY_SOURCES}
      COMMENT "headstart: the Python package in build/python")
    add_custom_target(headstart_python_files ALL DEPENDS ${CMAKE_BINARY_DIR}/python/headstart.stamp)
    # The interpreter the module is built for, which `import headstart` names when another one
    # loads it (python/headstart/__init__.py).
    file(GENERATE OUTPUT ${CMAKE_BINARY_DIR}/python/headstart/_build_info.py CONTENT
"# Written by CMake: the interpreter headstart's compiled module was built for.
PYTHON = \"${Python3_EXECUTABLE}\"
PYTHON_VERSION = \"${Python3_VERSION_MAJOR}.${Python3_VERSION_MINOR}\"
")
    add_dependencies(headstart_python headstart_python_files)
    # Where the package goes is decided at install time, for the prefix given then (cmake
    # --install build --prefix P): the first folder of the interpreter's own search path under
    # P (site.getsitepackages() and the user site: /usr/local/lib/python3.11/dist-packages for
    # /usr/local, ~/.local/lib/python3.11/site-packages for ~/.local), else P/lib/pythonX.Y/
    # site-packages with a note to put it on PYTHONPATH (scripts/python-install-dir.py).
    # HEADSTART_PYTHON_PACKAGE_DIR, relative to the prefix or absolute, overrides the choice.
    set(HEADSTART_PYTHON_PACKAGE_DIR "" CACHE STRING
      "Where the Python package is installed (empty: the interpreter's site folder under the prefix)")
    install(CODE "
      set(_hs_dir \"${HEADSTART_PYTHON_PACKAGE_DIR}\")
      if(_hs_dir STREQUAL \"\")
        execute_process(COMMAND \"${Python3_EXECUTABLE}\"
          \"${CMAKE_CURRENT_SOURCE_DIR}/scripts/python-install-dir.py\" \"\${CMAKE_INSTALL_PREFIX}\"
          OUTPUT_VARIABLE _hs_dir OUTPUT_STRIP_TRAILING_WHITESPACE RESULT_VARIABLE _hs_rc)
        if(NOT _hs_rc EQUAL 0)
          message(FATAL_ERROR \"headstart: could not choose the Python package's folder\")
        endif()
      elseif(NOT IS_ABSOLUTE \"\${_hs_dir}\")
        set(_hs_dir \"\${CMAKE_INSTALL_PREFIX}/\${_hs_dir}\")
      endif()
      file(INSTALL DESTINATION \"\${_hs_dir}/headstart\" TYPE MODULE
           FILES \"$<TARGET_FILE:headstart_python>\")
      file(INSTALL DESTINATION \"\${_hs_dir}/headstart\" TYPE FILE
           FILES ${HEADSTART_PY_SOURCES} \"${CMAKE_BINARY_DIR}/python/headstart/_build_info.py\")
      message(STATUS \"headstart: the Python package is in \${_hs_dir}/headstart\")
    ")
    if(HEADSTART_BUILD_TESTS)
      add_test(NAME python COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider
               ${CMAKE_CURRENT_SOURCE_DIR}/python/tests)
      set_tests_properties(python PROPERTIES TIMEOUT 600
        ENVIRONMENT "PYTHONPATH=${CMAKE_BINARY_DIR}/python;PYTHONDONTWRITEBYTECODE=1;HEADSTART_CLI=$<TARGET_FILE:headstart_cli>")
    endif()
    message(STATUS "headstart: Python module on (${Python3_EXECUTABLE}, pybind11 ${pybind11_VERSION})")
  else()
    message(STATUS "headstart: Python module off (python3-dev or pybind11-dev missing)")
  endif()
endif()
# The README's first example as written (scripts/readme-examples.sh), its Python block too
# where the module is built.
if(HEADSTART_BUILD_TESTS)
  if(HEADSTART_PYTHON_BUILT)
    add_test(NAME readme COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/scripts/readme-examples.sh
             $<TARGET_FILE:headstart_cli> ${CMAKE_BINARY_DIR}/python)
  else()
    add_test(NAME readme COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/scripts/readme-examples.sh
             $<TARGET_FILE:headstart_cli>)
  endif()
  set_tests_properties(readme PROPERTIES TIMEOUT 300)
  if(HEADSTART_PYTHON_BUILT)
    # pip install . into a scratch venv and user base, cmake --install into a scratch prefix,
    # each used from there (scripts/python-install-test.sh).
    add_test(NAME python-install COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/scripts/python-install-test.sh
             ${CMAKE_BINARY_DIR} $<TARGET_FILE:headstart_cli>)
    set_tests_properties(python-install PROPERTIES TIMEOUT 300)
  endif()
endif()
if(HEADSTART_BUILD_BENCH)
  add_subdirectory(bench)
endif()
if(HEADSTART_FUZZ)
  add_subdirectory(fuzz)
endif()

# Installable CMake package: find_package(headstart) gives headstart::headstart.
install(TARGETS headstart headstart_cli EXPORT headstartTargets
        RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR}
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/headstart DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(DIRECTORY models/ DESTINATION ${CMAKE_INSTALL_DATADIR}/headstart/models
        FILES_MATCHING PATTERN "*.pt" PATTERN "*.json")
install(EXPORT headstartTargets NAMESPACE headstart:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/headstart)
include(CMakePackageConfigHelpers)
configure_package_config_file(cmake/headstartConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/headstartConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/headstart)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/headstartConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/headstartConfig.cmake
              ${CMAKE_CURRENT_BINARY_DIR}/headstartConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/headstart)
