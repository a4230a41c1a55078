# symfish firmware: setpoint-table player for Arduino Uno and Mega (16 MHz).
#   make                     both MCUs, with and without the compiled-in table,
#                            plus the simavr harness
#   make TABLE=path/to.h     use an exported table header (default table_default.h)
#   make BUILD=/tmp/fw       put every output under another directory
#   make fuzz                host build of the frame parser + libFuzzer (clang)
#   make size                avr-size of both MCUs
# Outputs: $(BUILD)/<mcu>/symfish.elf|.hex, symfish-notable.elf, $(BUILD)/host/*

TABLE ?= table_default.h
BUILD ?= build
MCUS  := atmega328p atmega2560
F_CPU := 16000000UL

CC_AVR  ?= avr-gcc
OBJCOPY ?= avr-objcopy
AVRSIZE ?= avr-size
CC_HOST ?= gcc
CLANG   ?= clang

SRC := src/main.c src/player.c src/link.c src/uart.c src/frame.c src/table.c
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
	@mkdir -p $(dir $@)
	$(CC_AVR) -mmcu=$* $(AVR_CFLAGS) $(AVR_LDFLAGS) -o $@ $(SRC)

$(BUILD)/%/symfish-notable.elf: $(SRC) $(HDR) $(BUILD)/symfish_table.h
	@mkdir -p $(dir $@)
	$(CC_AVR) -mmcu=$* $(AVR_CFLAGS) -DSYMFISH_NO_TABLE $(AVR_LDFLAGS) -o $@ $(SRC)

# Test build: the main loop hangs after 25 frames (proves the watchdog).
$(BUILD)/%/symfish-hang.elf: $(SRC) $(HDR) $(BUILD)/symfish_table.h
	@mkdir -p $(dir $@)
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
