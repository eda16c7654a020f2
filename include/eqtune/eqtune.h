/* eqtune: the whole public API in one include (libeqtune; pkg-config eqtune, or
 * find_package(eqtune) and the target eqtune::eqtune). Each header documents its part. */
#ifndef EQTUNE_EQTUNE_H
#define EQTUNE_EQTUNE_H

#include "eqtune/version.h"

#include "eqtune/error.h"
#include "eqtune/model.h"
#include "eqtune/solver.h"
#include "eqtune/modes.h"
#include "eqtune/fe.h"
#include "eqtune/envelope.h"
#include "eqtune/track.h"
#include "eqtune/comfort.h"
#include "eqtune/objective.h"
#include "eqtune/robust.h"
#include "eqtune/design.h"
#include "eqtune/constraints.h"
#include "eqtune/optimizer.h"
#include "eqtune/pareto.h"
#include "eqtune/sweep.h"
#include "eqtune/config.h"

#endif /* EQTUNE_EQTUNE_H */
