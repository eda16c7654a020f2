# Build the embedding example with pkg-config:
#   PKG_CONFIG_PATH=PREFIX/lib/pkgconfig make -C examples/embed
# libeqtune is static by default, which needs its dependencies on the link line too
# (pkg-config --static: lapacke, libconfig, nlopt, OpenMP, -lm). Against a shared
# libeqtune.so (-DBUILD_SHARED_LIBS=ON) plain --libs is enough: make PKG_CONFIG_FLAGS=
PKG_CONFIG ?= pkg-config
PKG_CONFIG_FLAGS ?= --static
CFLAGS ?= -O2 -Wall -Wextra
EQTUNE_CFLAGS = -std=c11 $(shell $(PKG_CONFIG) --cflags eqtune)
EQTUNE_LIBS = $(shell $(PKG_CONFIG) $(PKG_CONFIG_FLAGS) --libs eqtune)

embed: embed.c
	$(CC) $(EQTUNE_CFLAGS) $(CFLAGS) -o $@ $< $(LDFLAGS) $(EQTUNE_LIBS) $(LDLIBS)

clean:
	rm -f embed

.PHONY: clean
