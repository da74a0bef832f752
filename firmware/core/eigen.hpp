// The one way firmware includes Eigen: fixed sizes only, no heap, no iostream,
// and Eigen's asserts routed to our invariant handler (newlib's assert would
// drag in stdio and malloc).
#pragma once
#include "firmware/core/invariant.hpp"

#ifndef EIGEN_NO_MALLOC
#define EIGEN_NO_MALLOC
#endif
#ifndef EIGEN_NO_IO
#define EIGEN_NO_IO
#endif
#ifndef eigen_assert
#define eigen_assert(x) SWARMSAT_INVARIANT(x)
#endif

#include <Eigen/Cholesky>
#include <Eigen/Core>
