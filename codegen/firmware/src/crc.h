/* CRC-16/XMODEM: avr-libc on the board; the avr-libc reference C on hosts. */
#ifndef SYMFISH_CRC_H
#define SYMFISH_CRC_H
#include <stdint.h>
#ifdef __AVR__
#include <util/crc16.h>
#else
/* Equivalent C given in the avr-libc documentation of _crc_xmodem_update. */
static inline uint16_t _crc_xmodem_update(uint16_t crc, uint8_t data)
{
    crc = crc ^ ((uint16_t)data << 8);
    for (int i = 0; i < 8; i++)
        crc = (crc & 0x8000u) ? (uint16_t)((crc << 1) ^ 0x1021u) : (uint16_t)(crc << 1);
    return crc;
}
#endif
#endif
