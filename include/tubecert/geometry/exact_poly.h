// Forwarding header: characteristic polynomials and Schur–Cohn moved to the exact module.
// Include "tubecert/exact/charpoly.h" instead (namespace tubecert::exact; the functions are
// also declared in namespace tubecert). Nothing in this repository includes this header any
// more; it stays, installed, for code outside that still does.
#pragma once

#include "tubecert/exact/charpoly.h"
