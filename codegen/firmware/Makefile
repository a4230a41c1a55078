# symfish firmware: setpoint-table player for Arduino Uno and Mega (16 MHz).
#   make                     every MCU that can play the table (Uno: <= 2 joints,
#                            Mega: <= 3), with and without the compiled-in table,
#                            plus the simavr harness
#   make TABLE=path/to.h     use an exported table header (default table_default.h);
#                            a 3-joint table builds for the Mega (atmega2560) only
#   make MCUS=atmega2560     only these MCUs (refused up front if one cannot play it)
#   make BUILD=/tmp/fw       put every output under another directory
#   make fuzz                host build of the frame parser + libFuzzer (clang)
#   make size                avr-size of both MCUs
# Outputs: $(BUILD)/<mcu>/symfish.elf|.hex, symfish-notable.elf, $(BUILD)/host/*

TABLE ?= table_default.h
BUILD ?= build
F_CPU := 16000000UL

# What the firmware plays (symfish/export/firmware.py states it; a test checks
# these against it and src/board.h, src/protocol.h). The MCUs are picked from
# the table's joint count, so a table a board cannot play fails here, first,
# with the reason, instead of deep in the C build.
ALL_MCUS := atmega328p atmega2560
BOARD_atmega328p := Uno
BOARD_atmega2560 := Mega
MAX_JOINTS_atmega328p := 2
MAX_JOINTS_atmega2560 := 3
RATE_MIN := 40
RATE_MAX := 100
ifneq ($(filter-out clean fuzz harness,$(or $(MAKECMDGOALS),all)),)
ifeq ($(wildcard $(TABLE)),)
$(error table header TABLE=$(TABLE) not found (write one with: symfish export MODEL --format h --out FILE.h))
endif
TABLE_JOINTS := $(shell sed -n 's/^\#define SYMFISH_TABLE_JOINTS \([0-9][0-9]*\).*/\1/p' "$(TABLE)")
TABLE_RATE := $(shell sed -n 's/^\#define SYMFISH_TABLE_RATE_HZ \([0-9][0-9]*\).*/\1/p' "$(TABLE)")
ifeq ($(TABLE_JOINTS)$(TABLE_RATE),)
$(error $(TABLE) is not a symfish table header (no SYMFISH_TABLE_JOINTS / SYMFISH_TABLE_RATE_HZ))
endif
ifneq ($(shell [ $(TABLE_RATE) -ge $(RATE_MIN) ] && [ $(TABLE_RATE) -le $(RATE_MAX) ] && echo ok),ok)
$(error $(TABLE): rate $(TABLE_RATE) Hz, the firmware plays $(RATE_MIN)-$(RATE_MAX) Hz (one sample per servo frame); export it again with --rate in that range)
endif
fits = $(shell [ $(TABLE_JOINTS) -ge 1 ] && [ $(TABLE_JOINTS) -le $(MAX_JOINTS_$(1)) ] && echo $(1))
FIT_MCUS := $(strip $(foreach m,$(ALL_MCUS),$(call fits,$(m))))
ifeq ($(FIT_MCUS),)
$(error $(TABLE): $(TABLE_JOINTS) joints; the Uno drives at most 2 and the Mega at most 3 (one Timer1 channel per joint))
endif
# A rule for one MCU stops first, with the reason, when that MCU cannot play the table.
need_fit = $(if $(filter $(1),$(FIT_MCUS)),,$(error $(TABLE) has $(TABLE_JOINTS) joints; $(1) ($(BOARD_$(1))) drives at most $(MAX_JOINTS_$(1)); build it for: MCUS="$(FIT_MCUS)"))
ifeq ($(origin MCUS),undefined)
MCUS := $(FIT_MCUS)
ifneq ($(MCUS),$(ALL_MCUS))
$(info $(TABLE): $(TABLE_JOINTS) joints: building for $(foreach m,$(MCUS),$(m) ($(BOARD_$(m)))) only)
endif
else
ifneq ($(filter-out $(ALL_MCUS),$(MCUS)),)
$(error MCUS=$(MCUS): the firmware supports $(ALL_MCUS))
endif
$(foreach m,$(MCUS),$(call need_fit,$(m)))
endif
endif

CC_AVR  ?= avr-gcc
OBJCOPY ?= avr-objcopy
AVRSIZE ?= avr-size
CC_HOST ?= gcc
CLANG   ?= clang

SRC := src/main.c src/player.c src/link.c src/uart.c src/frame.c src/table.c src/store.c
HDR := $(wildcard src/*.h)
AVR_CFLAGS := -std=gnu99 -Os -g -Wall -Wextra -Wno-unused-variable -Werror \
  -ffunction-sections -fdata-sections -DF_CPU=$(F_CPU) -Isrc -I$(BUILD)
AVR_LDFLAGS := -Wl,--gc-sections
SAN := -fsanitize=address,undefined -fno-sanitize-recover=all -g -O1

ELFS := $(foreach m,$(MCUS),$(BUILD)/$(m)/symfish.elf $(BUILD)/$(m)/symfish-notable.elf)
HEXS := $(foreach m,$(MCUS),$(BUILD)/$(m)/symfish.hex)

.PHONY: all firmware harness fuzz size clean
all: firmware
# The harness needs libsimavr-dev; without it `make` still builds the firmware.
ifneq ($(wildcard /usr/include/simavr/sim_avr.h),)
all: harness
endif
firmware: $(ELFS) $(HEXS)
harness: $(BUILD)/host/harness
fuzz: $(BUILD)/host/fuzz_frame $(BUILD)/host/corpus_run

# The table header is copied only when it changed, so rebuilds stay minimal.
$(BUILD)/symfish_table.h: FORCE
	@mkdir -p $(BUILD)
	@cmp -s "$(TABLE)" $@ || cp "$(TABLE)" $@
FORCE:

$(BUILD)/%/symfish.elf: $(SRC) $(HDR) $(BUILD)/symfish_table.h
	$(call need_fit,$*)@mkdir -p $(dir $@)
	$(CC_AVR) -mmcu=$* $(AVR_CFLAGS) $(AVR_LDFLAGS) -o $@ $(SRC)

$(BUILD)/%/symfish-notable.elf: $(SRC) $(HDR) $(BUILD)/symfish_table.h
	$(call need_fit,$*)@mkdir -p $(dir $@)
	$(CC_AVR) -mmcu=$* $(AVR_CFLAGS) -DSYMFISH_NO_TABLE $(AVR_LDFLAGS) -o $@ $(SRC)

# Test build: the main loop hangs after 25 frames (proves the watchdog).
$(BUILD)/%/symfish-hang.elf: $(SRC) $(HDR) $(BUILD)/symfish_table.h
	$(call need_fit,$*)@mkdir -p $(dir $@)
	$(CC_AVR) -mmcu=$* $(AVR_CFLAGS) -DSYMFISH_TEST_HANG $(AVR_LDFLAGS) -o $@ $(SRC)

$(BUILD)/%/symfish.hex: $(BUILD)/%/symfish.elf
	$(OBJCOPY) -O ihex -R .eeprom $< $@

$(BUILD)/host/harness: sim/harness.c
	@mkdir -p $(dir $@)
	$(CC_HOST) -O2 -Wall -Wextra -I/usr/include/simavr -o $@ $< -lsimavr -lutil

$(BUILD)/host/fuzz_frame: fuzz/fuzz_frame.c src/frame.c src/frame.h src/crc.h
	@mkdir -p $(dir $@)
	$(CLANG) -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=all -g -O1 \
	  -Isrc -o $@ fuzz/fuzz_frame.c src/frame.c

$(BUILD)/host/corpus_run: fuzz/corpus_run.c src/frame.c src/frame.h src/crc.h
	@mkdir -p $(dir $@)
	$(CLANG) $(SAN) -Isrc -o $@ fuzz/corpus_run.c src/frame.c

size: firmware
	@for m in $(MCUS); do $(AVRSIZE) --format=avr --mcu=$$m $(BUILD)/$$m/symfish.elf; done

clean:
	rm -rf $(BUILD)
