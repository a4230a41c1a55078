/* symfish setpoint table — generated, do not edit */
#ifndef SYMFISH_TABLE_H
#define SYMFISH_TABLE_H
#include <stdint.h>
#ifdef __AVR__
#include <avr/pgmspace.h>
#else
#ifndef PROGMEM
#define PROGMEM
#endif
#endif
#define SYMFISH_TABLE_JOINTS 2
#define SYMFISH_TABLE_LENGTH 50
#define SYMFISH_TABLE_RATE_HZ 50
#define SYMFISH_TABLE_CRC16 0x5830u
static const uint16_t symfish_min_us[SYMFISH_TABLE_JOINTS] = {900, 900};
static const uint16_t symfish_max_us[SYMFISH_TABLE_JOINTS] = {2100, 2100};
static const uint16_t symfish_neutral_us[SYMFISH_TABLE_JOINTS] = {1500, 1500};
static const uint16_t symfish_table[SYMFISH_TABLE_LENGTH][SYMFISH_TABLE_JOINTS] PROGMEM = {
  {1500, 1300},
  {1538, 1302},
  {1575, 1306},
  {1610, 1314},
  {1645, 1325},
  {1676, 1338},
  {1705, 1354},
  {1731, 1373},
  {1753, 1393},
  {1771, 1415},
  {1785, 1438},
  {1795, 1463},
  {1799, 1487},
  {1799, 1513},
  {1795, 1537},
  {1785, 1562},
  {1771, 1585},
  {1753, 1607},
  {1731, 1627},
  {1705, 1646},
  {1676, 1662},
  {1645, 1675},
  {1610, 1686},
  {1575, 1694},
  {1538, 1698},
  {1500, 1700},
  {1462, 1698},
  {1425, 1694},
  {1390, 1686},
  {1355, 1675},
  {1324, 1662},
  {1295, 1646},
  {1269, 1627},
  {1247, 1607},
  {1229, 1585},
  {1215, 1562},
  {1205, 1537},
  {1201, 1513},
  {1201, 1487},
  {1205, 1463},
  {1215, 1438},
  {1229, 1415},
  {1247, 1393},
  {1269, 1373},
  {1295, 1354},
  {1324, 1338},
  {1355, 1325},
  {1390, 1314},
  {1425, 1306},
  {1462, 1302},
};
#endif
