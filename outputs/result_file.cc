#include "engine/errors.h"
