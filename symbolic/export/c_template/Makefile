# Builds the exported vehicle with the system C compiler: a static and a
# shared library and the example.  Warnings on; the build has none.
CC      ?= cc
CFLAGS  ?= -O2
override CFLAGS += -Wall -Wextra -fPIC
LDLIBS  = -lm

MODEL   = crosswind_model.o
DRIVER  = cw_model.o cw_equilibrium.o cw_gust.o cw_filter.o cw_cwc.o cw_quasistatic.o parameters.o
OBJECTS = $(MODEL) $(DRIVER)

.PHONY: all clean

all: libcrosswind_vehicle.a libcrosswind_vehicle.so example

$(DRIVER): crosswind_vehicle.h crosswind_config.h cw_internal.h crosswind_model.h
$(MODEL): crosswind_model.h

libcrosswind_vehicle.a: $(OBJECTS)
	$(AR) rcs $@ $^

libcrosswind_vehicle.so: $(OBJECTS)
	$(CC) -shared -o $@ $^ $(LDLIBS)

example: example.o libcrosswind_vehicle.a
	$(CC) -o $@ example.o libcrosswind_vehicle.a $(LDLIBS)

example.o: crosswind_vehicle.h

clean:
	rm -f *.o libcrosswind_vehicle.a libcrosswind_vehicle.so example
