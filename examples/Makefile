# Build every example with pattern rules and the depfiles matc writes: touching
# a texture rebuilds only the materials that read it.
#   make -C examples MATC=path/to/matc
MATC ?= matc
OUT ?= build
SOURCES := $(sort $(wildcard *.mat))
STAMPS := $(SOURCES:%.mat=$(OUT)/%.stamp)

all: $(STAMPS)

# One .mat file may hold several materials, so a stamp stands for its outputs.
$(OUT)/%.stamp: %.mat
	$(MATC) build $< -o $(OUT) --depfile $(OUT)/$*.d -MT $@
	@touch $@

clean:
	rm -rf $(OUT)

.PHONY: all clean

-include $(STAMPS:.stamp=.d)
