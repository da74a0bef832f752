// GroundStation is header-only geometry over frames.cpp; this translation
// unit exists so the component has the same layout as its siblings and the
// header is compiled on its own.
#include "port_host/sim/orbit/ground_station.hpp"
