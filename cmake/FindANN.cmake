# FindANN: ANN 1.1.2 (Arya & Mount, Debian libann-dev), which ships neither a
# CMake config nor a pkg-config file. Defines ANN_FOUND, ANN_VERSION (from
# ANNversion in ANN/ANN.h) and the imported target ANN::ANN.
find_path(ANN_INCLUDE_DIR NAMES ANN/ANN.h)
find_library(ANN_LIBRARY NAMES ANN ann)

if(ANN_INCLUDE_DIR AND EXISTS "${ANN_INCLUDE_DIR}/ANN/ANN.h")
  file(STRINGS "${ANN_INCLUDE_DIR}/ANN/ANN.h" _ann_version_line
       REGEX "^#define[ \t]+ANNversion[ \t]+\"[^\"]*\"")
  string(REGEX REPLACE ".*\"([^\"]*)\".*" "\\1" ANN_VERSION "${_ann_version_line}")
  unset(_ann_version_line)
endif()

include(FindPackageHandleStandardArgs)
find_package_handle_standard_args(ANN REQUIRED_VARS ANN_LIBRARY ANN_INCLUDE_DIR
                                  VERSION_VAR ANN_VERSION)

if(ANN_FOUND AND NOT TARGET ANN::ANN)
  add_library(ANN::ANN UNKNOWN IMPORTED)
  set_target_properties(ANN::ANN PROPERTIES IMPORTED_LOCATION "${ANN_LIBRARY}"
                        INTERFACE_INCLUDE_DIRECTORIES "${ANN_INCLUDE_DIR}")
endif()
mark_as_advanced(ANN_INCLUDE_DIR ANN_LIBRARY)
