/* TEST-ONLY stand-in for Windows' bcryptprimitives.dll, which Rust's std
 * imports (ProcessPrng) and Windows 10+ ships but Debian's Wine 8.0 lacks
 * (the exe then exits at once with code 53). tests/suites/portable builds it
 * with mingw and puts it beside a copy of swathplan.exe in its scratch
 * folder only. Never ship it: real Windows has the real one. */
#include <windows.h>

BOOLEAN WINAPI SystemFunction036(PVOID buffer, ULONG length); /* RtlGenRandom, advapi32 */

__declspec(dllexport) BOOL WINAPI ProcessPrng(PBYTE data, SIZE_T length)
{
    while (length > 0) {
        ULONG n = length > 0x40000000 ? 0x40000000 : (ULONG)length;
        if (!SystemFunction036(data, n))
            return FALSE;
        data += n;
        length -= n;
    }
    return TRUE;
}
