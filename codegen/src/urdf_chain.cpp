#include "rdyn/urdf_chain.hpp"
