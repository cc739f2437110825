# The JIT (rdyn/jit.hpp, make_dynamics of a URDF not compiled in): agreement with the templated
# algorithms, cache hits, corrupt entries, no compiler, unwritable cache, compile failures,
# processes sharing the cache, hostile file names. Each test uses its own cache folder.
fopid_add_gtest(test_jit SOURCES test_jit.cpp LIBS fopid_app rdyn_codegen)
if(TARGET fopid)
  add_dependencies(test_jit fopid)
endif()
