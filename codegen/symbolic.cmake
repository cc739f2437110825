# Symbolic core: hash-consed expression graph (an Eigen scalar), the linear folding and sum
# balancing passes and the straight-line C++ emitter.
target_sources(rdyn PRIVATE
  ${CMAKE_CURRENT_LIST_DIR}/src/symbolic/expr.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/symbolic/emit.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/symbolic/linear_fold.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/symbolic/balance.cpp
)
