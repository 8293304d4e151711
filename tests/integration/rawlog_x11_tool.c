/* Tiny X11 helper for the RawLogViewer screenshot (doc/img/rawlogviewer.png) under Xvfb, where no
 * window manager sizes the windows:  rawlog_x11_tool resize W H   (every top-level window)
 *                                    rawlog_x11_tool click X Y    (left click through XTEST)
 * Build: cc rawlog_x11_tool.c -o rawlog_x11_tool -lX11 -l:libXtst.so.6 */
#include <X11/Xlib.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* From <X11/extensions/XTest.h> (the header is not installed; the library is). */
extern int XTestFakeMotionEvent(Display*, int screen, int x, int y, unsigned long delay);
extern int XTestFakeButtonEvent(Display*, unsigned int button, Bool press, unsigned long delay);

int main(int argc, char** argv) {
  if (argc != 4) {
    fprintf(stderr, "usage: %s resize W H | click X Y\n", argv[0]);
    return 2;
  }
  Display* d = XOpenDisplay(NULL);
  if (!d) {
    fprintf(stderr, "cannot open display\n");
    return 1;
  }
  const int a = atoi(argv[2]), b = atoi(argv[3]);
  if (strcmp(argv[1], "resize") == 0) {
    Window root = DefaultRootWindow(d), parent, *children = NULL;
    unsigned int n = 0;
    XQueryTree(d, root, &root, &parent, &children, &n);
    for (unsigned int i = 0; i < n; ++i) {
      XWindowAttributes wa;
      if (XGetWindowAttributes(d, children[i], &wa) && wa.map_state == IsViewable && wa.width > 200)
        XMoveResizeWindow(d, children[i], 0, 0, (unsigned)a, (unsigned)b);
    }
    if (children) XFree(children);
  } else if (strcmp(argv[1], "click") == 0) {
    XTestFakeMotionEvent(d, -1, a, b, 0);
    XTestFakeButtonEvent(d, 1, True, 0);
    XTestFakeButtonEvent(d, 1, False, 50);
  } else {
    return 2;
  }
  XSync(d, False);
  XCloseDisplay(d);
  return 0;
}
