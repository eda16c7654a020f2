/* placeholder: module being written */
typedef int eqtune_placeholder_overrides;
