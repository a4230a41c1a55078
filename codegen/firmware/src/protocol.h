/* symfish link protocol: constants shared by the firmware and its host build.
 *
 * Wire format (both directions): 0x00 COBS(raw) 0x00, where
 *   raw = seq:u8 type:u8 len:u8 payload[len] crc:u16le
 * and crc = CRC-16 with the XMODEM polynomial 0x1021 (avr-libc
 * _crc_xmodem_update, Python binascii.crc_hqx) seeded with 0xFFFF (i.e.
 * CRC-16/CCITT-FALSE) over seq, type, len and payload: with XMODEM's zero
 * seed a deleted or added leading 0x00 would go unnoticed. The length byte makes truncated or spliced frames fail for sure,
 * not only with the CRC's 2^-16 chance; noise passes both with ~2^-24.
 * Every frame starts with the delimiter too, so a frame cut short (by a reset
 * of either side) ends there and never merges with the next one; receivers
 * skip empty frames (leading or repeated delimiters).
 * Every request is answered by ACK or NAK with the request's seq; the first
 * reply payload byte is the request type. NAK adds reason:u8 detail:u16le.
 * Keep in step with symfish/link/protocol.py.
 */
#ifndef SYMFISH_PROTOCOL_H
#define SYMFISH_PROTOCOL_H

/* v2: frames start with 0x00; CLEAR_RESET; STATUS reset flags stay set
 * (with RESET_UNSEEN) until CLEAR_RESET.
 * v3: BEGIN carries the per-joint slew limit, SET its failsafe timeout;
 * PERSIST; STATUS adds joints, persisted-table state, failsafe and slew.
 * HELLO's request and reply layout is the same in every version (the
 * version is its first reply byte), so either side can name both. */
#define SYMFISH_PROTO_VERSION 3u
#define SYMFISH_FW_MAJOR 1u
#define SYMFISH_FW_MINOR 2u

#define SYMFISH_MAX_PAYLOAD 66u   /* chunk: offset u16 + 32 samples u16 */
#define SYMFISH_MAX_CHUNK_VALUES 32u
#define SYMFISH_RAW_MAX (3u + SYMFISH_MAX_PAYLOAD + 2u)
#define SYMFISH_ENC_MAX (SYMFISH_RAW_MAX + 2u)  /* COBS(raw) and one delimiter */
#define SYMFISH_WIRE_MAX (SYMFISH_ENC_MAX + 1u) /* a whole frame on the wire */
#define SYMFISH_SEQ_UNSOLICITED 0xFFu
#define SYMFISH_CRC_INIT 0xFFFFu   /* frame CRC seed (the table CRC uses 0) */

/* request types */
#define MSG_HELLO 0x01u
#define MSG_BEGIN 0x02u   /* joints u8, rate_hz u8, length u16, crc u16,
                             max step u16 per joint (µs per frame) */
#define MSG_CHUNK 0x03u   /* offset u16 (value index), values u16[] */
#define MSG_COMMIT 0x04u
#define MSG_START 0x05u
#define MSG_STOP 0x06u
#define MSG_SET 0x07u     /* joint u8, pulse_us u16, timeout_ms u16 */
#define MSG_STATUS 0x08u
#define MSG_CLEAR_RESET 0x09u  /* ACK data: the reset flags it cleared u8 */
#define MSG_PERSIST 0x0Au /* write the active uploaded table to EEPROM;
                             ACK data: bytes to write u16 */
#define MSG_FORGET 0x0Bu  /* invalidate the persisted table; ACK data: 1 if it
                             was playing (the board then restarts, stopped) */
/* reply types */
#define MSG_ACK 0x80u
#define MSG_NAK 0x81u

/* NAK reason codes */
#define R_BAD_FRAME 1u      /* COBS, CRC or length of the frame is wrong */
#define R_UNKNOWN_TYPE 2u
#define R_BAD_LENGTH 3u     /* payload length wrong for the type */
#define R_BAD_JOINTS 4u     /* joint count differs from the board's */
#define R_BAD_RATE 5u       /* rate outside [RATE_MIN, RATE_MAX] Hz */
#define R_TOO_BIG 6u        /* table longer than the RAM buffer, or empty */
#define R_NO_UPLOAD 7u      /* chunk/commit without begin-table */
#define R_BAD_OFFSET 8u     /* chunk not at the next expected value */
#define R_OUT_OF_LIMITS 9u  /* a pulse outside the board's per-joint limits */
#define R_INCOMPLETE 10u    /* commit before every value arrived */
#define R_BAD_TABLE_CRC 11u /* whole-table CRC differs from begin-table's */
#define R_NO_TABLE 12u      /* start with no valid table */
#define R_BAD_JOINT 13u     /* set-single-setpoint joint index out of range */
#define R_SLEW 14u          /* a step between samples above the joint's limit */
#define R_BUSY 15u          /* the EEPROM is being written (detail: bytes left) */
#define R_BAD_TIMEOUT 16u   /* SET failsafe timeout of 0 ms */
#define R_BAD_STEP 17u      /* BEGIN slew limit of 0 (detail: joint) */

/* What the firmware plays; symfish/export/firmware.py states the same
 * numbers (checked by tests/firmware/test_fw_contract.py). */
#define SYMFISH_RATE_MIN 40u
#define SYMFISH_RATE_MAX 100u
#define SYMFISH_PULSE_MIN_US 400u   /* the compare ISR re-arms well within it */
#define SYMFISH_PULSE_MAX_US 2600u  /* also the stagger between channels */

/* STATUS reset flags: MCUSR at boot (PORF 0x01, EXTRF 0x02, BORF 0x04,
 * WDRF 0x08, JTRF 0x10) | RESET_UNSEEN, kept until CLEAR_RESET. Only a
 * power-on reset (PORF without WDRF) autostarts the compiled-in table; after
 * any other reset, or an unknown cause (MCUSR 0, e.g. cleared by a
 * bootloader), the board starts stopped at neutral. */
#define SYMFISH_RESET_UNSEEN 0x80u

/* STATUS persisted-table state (EEPROM): why it is (not) used at boot. */
#define STORE_NONE 0u          /* blank EEPROM: nothing was persisted */
#define STORE_VALID 1u
#define STORE_WRITING 2u       /* a PERSIST is being written now */
#define STORE_INCOMPLETE 3u    /* a write never finished (power lost) */
#define STORE_BAD_VERSION 4u
#define STORE_BAD_SHAPE 5u     /* joints, rate or length this board cannot play */
#define STORE_BAD_CRC 6u       /* record or table CRC mismatch */
#define STORE_OUT_OF_LIMITS 7u
#define STORE_FORMAT 1u        /* version of the EEPROM record */

/* Slew limit (µs per frame) when no uploaded limit applies: the compiled
 * table's own largest step (at least this), or this with no table. */
#define SYMFISH_DEFAULT_STEP_US 10u

/* BEGIN generated by symfish.link.boards: do not edit */
#define MCU_ID_ATMEGA328P 1u
#define MCU_ID_ATMEGA2560 2u
/* END generated by symfish.link.boards */

#endif
