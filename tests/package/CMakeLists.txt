# Package tests: the shared library's exports, and the installed package with the sample
# hosts of examples/ built against it (run_package_test.sh).
if(TARGET apparent_relief_shared)
  add_test(NAME PackageTest.SharedLibraryExportsOnlyTheCApi
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/check_exports.sh $<TARGET_FILE:apparent_relief_shared>
            ${AR_SOURCE_DIR}/include/apparent_relief/apparent_relief.h)
  set_tests_properties(PackageTest.SharedLibraryExportsOnlyTheCApi PROPERTIES LABELS package TIMEOUT 60)
endif()

# Needs the install rules and both libraries (ar_c_host links the shared one).
if(AR_INSTALL AND TARGET apparent_relief_shared)
  add_test(NAME PackageTest.InstallAndSampleHosts
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run_package_test.sh ${PROJECT_BINARY_DIR} ${AR_SOURCE_DIR})
  set_tests_properties(PackageTest.InstallAndSampleHosts PROPERTIES LABELS package TIMEOUT 600)
endif()

add_test(NAME PackageTest.StaticLibraryDefinesNoLoaderNames
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/check_static_symbols.sh $<TARGET_FILE:apparent_relief>)
set_tests_properties(PackageTest.StaticLibraryDefinesNoLoaderNames PROPERTIES LABELS package TIMEOUT 60)
