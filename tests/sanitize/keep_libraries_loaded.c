/* Linked into the executables of the sanitizer build (AR_SANITIZE: ar_keep_libraries_loaded()
 * in the top CMakeLists.txt), never into the module: a dlclose() that leaves the library
 * mapped, exported so that the Vulkan loader's calls bind to it. The loader unloads its driver (lavapipe, with LLVM) and layers (validation) when the instance is
 * destroyed, so by the time LeakSanitizer reports at exit, their frames read
 * "<unknown module>" and no suppression in cmake/lsan.supp can name them: every leak of a
 * driver or layer would fail a test, and a leak of ours could hide among them. Kept mapped,
 * their frames are symbolized and the suppressions match by library name, as they say. */
int dlclose(void* handle);

int dlclose(void* handle) {
  (void)handle;
  return 0;
}
