// Forwarding header: characteristic polynomials and Schur–Cohn moved to the exact module.
// Include "tubecert/exact/charpoly.h" in new code (namespace tubecert::exact; the functions
// are also declared in namespace tubecert for existing callers).
#pragma once

#include "tubecert/exact/charpoly.h"
