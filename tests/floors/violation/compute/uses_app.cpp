// A fixture for the floors check (never compiled): compute/ must not include solver/app/.
#include "app/bake.h"
